# Just a string.
EN1
