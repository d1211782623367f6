"""How fast BARN runs: the ``iapf bench`` keys of a physics run in a BARN world.

Each figure runs the batch worker's own :func:`~iapf.batch.worker.execute` (plant
built, run simulated, plant closed: what one run of ``iapf barn`` costs a worker) on
the BARN worlds the project carries (:func:`iapf.world.assets.barn_sample_dir`:
worlds 0, 2 and 250) with the default robot of ``iapf barn`` and the best planner in
BARN, ``route-iapf``:

- :func:`barn_real_time_factor`: simulated time over wall time of one run in world 0;
- :func:`barn_over_en3`: that factor over the factor of the same robot, planner and
  plant in the paper's EN3 (3 obstacles), measured in the same process: what 200-400
  cylinders cost, with the machine's load divided out;
- :func:`barn_lidar_real_time_factor`: the factor of that run under ``sensing: lidar``,
  and :func:`barn_lidar_over_truth` its ratio to the truth run's in the same process;
- :func:`barn_pass_estimate`: the minutes a pass of 300 worlds would take on
  ``workers`` processes, from the mean wall time of a run over the carried worlds
  (``300 * mean / workers``, the pool assumed to scale perfectly, which
  ``process_pool_speedup_2_workers`` measures apart), and the same for the worst case
  where every run lasts to the 100 s limit (``300 * (100 s / factor) / workers``).

Each run is timed the second time it runs in the process (:func:`_timed`): the first
pays the imports and first-use work a pool worker pays once for all its runs. On a
shared machine these vary by tens of percent from call to call.
"""

from __future__ import annotations

from dataclasses import dataclass

from iapf.batch.errors import BatchError
from iapf.batch.spec import RunSpec
from iapf.batch.worker import execute
from iapf.world.assets import barn_sample_dir, scenarios_dir
from iapf.world.barn import TASK, barn_scenario, world_indices
from iapf.world.scenario import Scenario, scenario_from_mapping
from iapf.world.yamlio import load_yaml_mapping

#: The worlds of a full BARN pass.
BARN_WORLDS = 300
#: Robot and planner of the figures: ``iapf barn``'s default robot and the best planner
#: in BARN (docs/barn.md), whose runs a user of ``iapf barn`` waits for.
ROBOT = "jackal"
PLANNER = "route-iapf"


@dataclass(frozen=True)
class BarnSpeed:
    """One measured run: simulated and wall time [s] and their ratio."""

    world: int
    sim_time_s: float
    wall_time_s: float

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.sim_time_s / self.wall_time_s


def _timed(scenario: Scenario, planner: str, plant: str, world: int) -> BarnSpeed:
    """The second of two runs of the same spec: the first pays what only a worker's
    first run pays (imports, the engine's and the registry's first-use work)."""
    spec = RunSpec(scenario, planner, plant)
    execute(spec)
    record = execute(spec).record
    if record.metrics is None:
        raise BatchError(f"BARN world {world} on {plant}: {record.error}")
    return BarnSpeed(world, record.metrics.sim_time_s, record.wall_time_s)


def measure_barn_run(
    plant: str, world: int = 0, planner: str = PLANNER, robot: str = ROBOT
) -> BarnSpeed:
    """One run of ``planner`` on ``plant`` in a carried BARN world, timed.

    Raises
    ------
    BatchError
        The run failed (its error is the message).
    """
    return _timed(barn_scenario(barn_sample_dir(), world, robot), planner, plant, world)


def barn_over_en3(plant: str, planner: str = PLANNER, robot: str = ROBOT) -> float:
    """Real-time factor in BARN world 0 over that in EN3 (same robot, planner, plant)."""
    path = scenarios_dir() / "en3.yaml"
    en3 = scenario_from_mapping(load_yaml_mapping(path) | {"robot": robot}, path)
    barn = measure_barn_run(plant, 0, planner, robot)
    return barn.real_time_factor / _timed(en3, planner, plant, -1).real_time_factor


def barn_real_time_factor(plant: str, world: int = 0, planner: str = PLANNER) -> float:
    """The bench keys ``barn_<plant>_real_time_factor`` (targets: Bullet >= 10,
    MuJoCo >= 30)."""
    return measure_barn_run(plant, world, planner).real_time_factor


def barn_lidar_real_time_factor(plant: str = "bullet", world: int = 0) -> float:
    """The bench key ``barn_<plant>_lidar_real_time_factor``: the factor of a run under
    ``sensing: lidar`` (the laser scanned, perceived and mapped; target on Bullet: >= 8)."""
    scenario = barn_scenario(barn_sample_dir(), world, ROBOT)
    lidar = scenario.model_copy(update={"sensing": "lidar"})
    return _timed(lidar, PLANNER, plant, world).real_time_factor


def barn_lidar_over_truth(plant: str = "bullet", world: int = 0) -> float:
    """Real-time factor under the laser over the factor with the truth, in the same
    process: what the laser costs a BARN run, with the machine's load divided out."""
    truth = measure_barn_run(plant, world).real_time_factor
    return barn_lidar_real_time_factor(plant, world) / truth


@dataclass(frozen=True)
class PassEstimate:
    """Minutes of a 300-world pass on ``workers`` processes (module docstring)."""

    runs: tuple[BarnSpeed, ...]
    workers: int

    @property
    def minutes(self) -> float:
        """From the mean wall time of the measured runs."""
        mean = sum(r.wall_time_s for r in self.runs) / len(self.runs)
        return BARN_WORLDS * mean / self.workers / 60.0

    @property
    def worst_minutes(self) -> float:
        """Every run to the time limit, at the measured runs' overall real-time factor."""
        factor = sum(r.sim_time_s for r in self.runs) / sum(r.wall_time_s for r in self.runs)
        return BARN_WORLDS * (TASK.time_limit / factor) / self.workers / 60.0


def barn_pass_estimate(plant: str = "bullet", workers: int = 2) -> PassEstimate:
    """Time every carried world once on ``plant`` and estimate a 300-world pass."""
    runs = tuple(measure_barn_run(plant, k) for k in world_indices(barn_sample_dir()))
    return PassEstimate(runs, workers)
