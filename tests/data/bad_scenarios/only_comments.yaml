# Nothing but a comment.
# name: EN1
