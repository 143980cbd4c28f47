"""The export flow: a trained tree to fixed-point C for the robot, its footprint measured with the cross
compilers, the C verified bit for bit against the Python reference, and the off-board runner's configuration
when the tree does not fit (docs/footprint.md).  The command line only renders what this returns."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from hevo.codegen.emit import NameError_, c_name, generate
from hevo.codegen.footprint import Footprint, measure
from hevo.codegen.harness import HarnessError, verify, worst_output_error
from hevo.config import ConfigError
from hevo.controller.fixed import QuantisationError, quantise
from hevo.controller.program import Program
from hevo.controller.robot_io import ir_inverse
from hevo.epuck import ROBOT_INPUTS
from hevo.files import atomic_write_text, dumps
from hevo.pipeline import Resolver, Scale, robot_ir_table, robot_jbot_compat
from hevo.sim.world import SENSORS
from hevo.tree import Tree

RAM_BUDGET = {"epuck1": 2048, "epuck2": 65536}  # bytes the controller may use beside the firmware
MAX_VERIFY = 1_000_000  # control cycles per stream


class Differs(Exception):
    """The generated C computed something else than the Python fixed-point reference."""


@dataclass
class Exported:
    tree: Tree
    out_dir: Path
    report: Footprint
    footprint: dict  # what footprint.json holds
    offboard: Path | None  # offboard.json, written when the tree does not fit


def robot_can_feed(prog: Program, tree_file: str | Path) -> None:
    """Refuse a tree that reads inputs the e-puck has no sensor for: on the robot they would stay 0."""
    missing = [SENSORS[i] for i in sorted(prog.sensors_read()) if SENSORS[i] not in ROBOT_INPUTS]
    if missing:
        raise ConfigError(
            f"{tree_file}: the tree reads {', '.join(missing)}, which the e-puck has no sensor for (it has "
            f"{', '.join(ROBOT_INPUTS)}); it runs in simulation only"
        )


def check_options(target: str, robot: str, ram_budget: int | None, steps: int | None) -> int:
    """The export options checked before anything is read; the RAM budget they give."""
    if target != "epuck":
        raise ConfigError(f"--target {target}: expected epuck")
    if robot not in RAM_BUDGET:
        raise ConfigError(f"--robot {robot}: expected one of {', '.join(RAM_BUDGET)}")
    budget = ram_budget if ram_budget is not None else RAM_BUDGET[robot]
    if budget < 1:
        raise ConfigError("--ram-budget must be a positive number of bytes")
    if steps is not None and not 1 <= steps <= MAX_VERIFY:
        raise ConfigError(f"--verify {steps}: expected a number of control cycles from 1 to {MAX_VERIFY}")
    return budget


def export_tree(
    tree_file: str | Path,
    scale: Scale | None = None,
    *,
    target: str = "epuck",
    robot: str = "epuck1",
    out: str | Path | None = None,
    ram_budget: int | None = None,
    cycles: bool = True,
    steps: int | None = None,
    say: Callable[[str], None] = print,
) -> Exported:
    """Generate, measure and (with `steps`) verify; write footprint.json, and offboard.json when it does not fit.

    Raises ConfigError for anything the user can fix (untrained nodes, sensors the robot lacks, names C cannot
    hold, a tree out of the fixed-point range, a missing toolchain) and Differs when the C disagrees."""
    budget = check_options(target, robot, ram_budget, steps)
    scale = scale or Scale()
    try:
        tree = scale.tree(tree_file)
        res = Resolver(tree)
        not_done = [f"{s.name} ({s.state})" for s in (res.status(n) for n in tree.order()) if s.state != "done"]
        if not_done:
            raise ConfigError(
                f"{tree_file}: cannot export before every node is trained: {', '.join(not_done)}; run hevo evolve"
            )
        jbot = robot_jbot_compat(tree)
        prog = res.program()
        robot_can_feed(prog, tree_file)
        fp = quantise(prog)
        out_dir = Path(out) if out else Path("export") / tree.name
        prefix = f"hevo_{c_name(tree.name)}".lower()
        ir = ir_inverse(robot_ir_table(tree))
        paths = generate(fp, tree.name, out_dir, jbot=jbot, source=str(tree_file), ir=ir)
        report = measure(fp, out_dir, prefix, robot, budget, cycles=cycles)
    except (QuantisationError, NameError_, HarnessError) as exc:
        raise ConfigError(str(exc)) from None
    data = {"tree": tree.name, "target": target, "files": [p.name for p in paths], **report.to_json()}
    if steps and report.fits:  # a tree that does not fit runs off board: nothing on board to verify
        root = tree.nodes[tree.root]
        task = root.make_task() if hasattr(root, "make_task") else None
        try:
            got = verify(fp, prog, task, out_dir, prefix, steps, jbot, ir)
        except HarnessError as exc:
            raise ConfigError(f"verification: {exc}") from None
        for name, r in got.items():
            say(f"{name}: {steps} control cycles per stream: " + (r if isinstance(r, str) else
                ", ".join(f"{k} {v}" for k, v in r.items())))  # fmt: skip
        if any(isinstance(r, dict) and "DIFFERS" in r.values() for r in got.values()):
            raise Differs(f"the generated C differs from the Python fixed-point reference: {got}")
        data["verified"] = got
        e = data["fixed_vs_float"] = worst_output_error(res.program(), fp, min(steps, 2000))
        say(f"fixed vs float over {e['steps']} cycles: the same primitive active in {100 * e['same_primitive']:.1f} % "
            f"of them, wheel-command error there at most {e['worst_same_primitive']:.4f} (median {e['median']:.5f}); "
            f"where an arbitrator's choice differs (a near tie rounded the other way) they differ by up to "
            f"{e['worst']:.4f}")  # fmt: skip
    atomic_write_text(out_dir / "footprint.json", dumps(data, indent=1) + "\n")
    offboard = None
    if not report.fits:
        offboard = out_dir / "offboard.json"
        cfg = {
            "tree": str(Path(tree_file).resolve()), "results": str(tree.results_dir.resolve()),
            "overrides": scale.overrides(), "robot": robot,
            "protocol": "epuck1-binary" if robot == "epuck1" else "epuck2", "why": report.over,
        }  # fmt: skip
        atomic_write_text(offboard, dumps(cfg, indent=1) + "\n")
    return Exported(tree, out_dir, report, data, offboard)
