"""Footprint of a generated controller, measured with the real cross compilers, not estimated.

RAM  = .data + .bss of the controller object + its worst-case stack (the larger of -fstack-usage along the
       runtime's call graph and the stack painted under simavr),
flash = .text + .data (the tables are in flash: PROGMEM on the AVR).
e-puck1 figures come from avr-gcc for the ATmega2560, the proxy for the dsPIC30F6014A (both 16-bit int, no
FPU; XC16 is not in Debian); e-puck2 figures from arm-none-eabi-gcc for the Cortex-M4.  Cycles per control
step are counted on the AVR under simavr, which is cycle-accurate.
"""

from __future__ import annotations

import re
import subprocess
from dataclasses import asdict, dataclass, field
from pathlib import Path

from hevo.codegen.harness import CFLAGS, HarnessError, available, build_and_run
from hevo.controller.fixed import F_KIND, F_NHID, F_NOUT, F_PARAM, FixedProgram
from hevo.controller.program import KIND_PREPROGRAMMED

EPUCK1_MIPS = 14.7456e6
CONTROL_PERIOD_S = 0.1
# who calls whom in the runtime (firmware/hevo_runtime.h): the static stack is the deepest chain
CALLS = {
    "step": ["step_ctrnn", "reset_subtree", "step_preprogrammed"],
    "step_ctrnn": ["dot", "sigma", "rate_times", "sat"],
    "reset_subtree": ["reset_node"],
    "reset_node": ["sigma"],
    "step_preprogrammed": ["offline", "sat"],
    "init": ["reset_subtree"],
}
OFFLINE_HOOK_STACK = 16  # bytes the firmware's offline hook may use, counted in the budget
COMPILERS = {
    "epuck1": ["avr-gcc", "-mmcu=atmega2560", "-Os"],
    "epuck2": ["arm-none-eabi-gcc", "-mcpu=cortex-m4", "-mthumb", "-Os", "-ffreestanding",
               "-fno-tree-loop-distribute-patterns"],
}  # fmt: skip
TABLE_LIMIT_BYTES = 32767  # int16 offsets; the largest object avr-gcc and the dsPIC PSV window take
SIZE = {"epuck1": "avr-size", "epuck2": "arm-none-eabi-size"}


@dataclass
class NodeFootprint:
    node: str
    flash_bytes: int  # its parameters
    ram_bytes: int  # its state


@dataclass
class Footprint:
    robot: str
    ram_bytes: int
    flash_bytes: int
    data_bytes: int
    bss_bytes: int
    stack_bytes: int
    ram_budget: int
    fits: bool
    cycles_per_step: int | None
    step_ms_on_epuck1: float | None
    nodes: list[NodeFootprint] = field(default_factory=list)
    over: list[str] = field(default_factory=list)
    stack_painted_bytes: int | None = None  # measured under simavr (with the offline hook's allowance)

    def to_json(self) -> dict:
        return asdict(self)


def _run(cmd: list[str], cwd: Path) -> str:
    res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=120, check=False)
    if res.returncode != 0:
        raise HarnessError(f"{cmd[0]} failed:\n{res.stderr[-3000:]}")
    return res.stdout


def worst_stack(su_text: str, prefix: str) -> int:
    """The deepest call chain's stack, from a gcc .su file."""
    frames: dict[str, int] = {}
    for line in su_text.splitlines():
        m = re.match(r".*:\d+:\d+:(\w+)\s+(\d+)\s+(\w+)", line)
        if m:
            frames[m.group(1).removeprefix(prefix + "_")] = int(m.group(2))

    def depth(fn: str, seen: tuple = ()) -> int:
        if fn == "offline":
            return OFFLINE_HOOK_STACK
        own = frames.get(fn, 0)
        kids = [depth(k, (*seen, fn)) for k in CALLS.get(fn, []) if k not in seen]
        return own + max(kids, default=0)

    return max(depth("step"), depth("init"))


def measure(
    fp: FixedProgram, gen_dir: Path, prefix: str, robot: str, ram_budget: int, cycles: bool = True
) -> Footprint:
    nodes = []
    for row, name in enumerate(fp.names):
        r = fp.nodes[row]
        end = int(fp.nodes[row + 1, F_PARAM]) if row + 1 < len(fp.names) else len(fp.params)  # rows in order
        b, c = int(r[F_NHID]), int(r[F_NOUT])
        if r[F_KIND] == KIND_PREPROGRAMMED:
            flash, state = 2 * (end - int(r[F_PARAM])), 2 * 2  # its table; segment and step
        else:
            flash, state = 2 * (end - int(r[F_PARAM])) + 4 * b, 6 * b + 6 * c + 2  # weights, rates, reset z; y, z, o, u
        nodes.append(NodeFootprint(name, flash, state))
    too_big = [
        f"the {what} table is {2 * n} B: the generated C indexes its tables with 16-bit offsets, and the e-puck1 "
        f"reads constant data through a 32 KB window"
        for what, n in (("parameter", len(fp.params)), ("rate", len(fp.rates)))
        if 2 * n > TABLE_LIMIT_BYTES
    ]
    if too_big:  # no compiler would take it: estimate from the node table and fall back to off board
        ram, flash = sum(n.ram_bytes for n in nodes), sum(n.flash_bytes for n in nodes)
        return Footprint(robot, ram, flash, 0, 0, 0, ram_budget, False, None, None, nodes, too_big)
    gen_dir = gen_dir.resolve()
    tool = COMPILERS[robot][0]
    if not available("avr" if robot == "epuck1" else "cm4"):
        raise HarnessError(f"measuring the {robot} footprint needs {tool} (apt-get install gcc-avr avr-libc simavr "
                           "gcc-arm-none-eabi qemu-system-arm)")  # fmt: skip
    work = gen_dir / f".build-{robot}"
    work.mkdir(exist_ok=True)
    obj = work / f"{prefix}.o"
    _run([*COMPILERS[robot], *CFLAGS, "-fstack-usage", "-c", str(gen_dir / f"{prefix}.c"), "-o", str(obj)], work)
    out = _run([SIZE[robot], "-A", str(obj)], work)
    sec = {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\.\S+)\s+(\d+)", out, re.M)}
    text = sum(v for k, v in sec.items() if k.startswith((".text", ".rodata", ".progmem")))
    data, bss = sec.get(".data", 0), sec.get(".bss", 0)
    stack = worst_stack((work / f"{prefix}.su").read_text(), prefix)
    ram = data + bss + stack
    n_cycles = painted = None
    if cycles and robot == "epuck1":
        # the worst step over random inputs and over the saturated ends, which drive arbitrators to switch;
        # the stack painted under those steps, return addresses, libgcc's helpers and the timer's interrupt in
        runs = (build_and_run("avr", gen_dir, prefix, work / "cycles", 1, 1000),
                build_and_run("avr", gen_dir, prefix, work / "cycles-extreme", 2, 1000, extreme=True))  # fmt: skip
        n_cycles = max(r.cycles_max for r in runs)
        painted = max(r.stack_max or 0 for r in runs) + OFFLINE_HOOK_STACK
        stack = max(stack, painted)
        ram = data + bss + stack
    fits = ram <= ram_budget
    over = [] if fits else [f"RAM {ram} B > budget {ram_budget} B (data {data}, bss {bss}, stack {stack})"]
    return Footprint(
        robot=robot, ram_bytes=ram, flash_bytes=text + data, data_bytes=data, bss_bytes=bss, stack_bytes=stack,
        ram_budget=ram_budget, fits=fits, cycles_per_step=n_cycles,
        step_ms_on_epuck1=None if n_cycles is None else round(1000 * n_cycles / EPUCK1_MIPS, 3), nodes=nodes,
        over=over, stack_painted_bytes=painted,
    )  # fmt: skip
