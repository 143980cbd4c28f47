"""Build hevo's firmware against the real robot libraries and check what XC16 would link (docs/firmware.md).

    python tools/check_firmware.py --epuck1 ~/e-puck-library --epuck2 ~/e-puck2_main-processor [--json]

Given checkouts of GCtronic's e-puck library and of the e-puck2 main-processor library (with its submodules),
it exports the shipped hybrid T-maze controller, then:

- compiles the e-puck1 HAL with avr-gcc (16-bit int, as XC16) against the library's own headers, and reads
  back the values of the constants the HAL passes (``ALL_ADC`` must not be ``MICRO_ONLY``);
- checks the e-puck1 link list (``EPUCK1_SRC`` in firmware/Makefile) without XC16, which Debian lacks: every
  library function the HAL calls is defined exactly once in it, no function is defined twice, and no function
  the list calls is defined elsewhere in the library but left out of the list;
- links a flashable e-puck2 image with the library's own build (``make -C firmware epuck2``) and prints its
  size line.

Exit status 0 when every check holds, 1 otherwise, 2 on bad arguments.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FIRMWARE = ROOT / "firmware"
C_KEYWORDS = {"if", "for", "while", "switch", "return", "sizeof", "do", "else", "case", "defined"}
# what XC16's own libraries (libc, libm, libpic30) provide, which the e-puck library calls
TOOLCHAIN = {"malloc", "free", "abs", "labs", "sqrt", "atan2", "atan", "sin", "cos", "fabs", "sprintf", "strlen",
             "memcpy", "memset", "__builtin_disi", "__builtin_nop", "asm", "__asm__", "Nop", "ClrWdt"}  # fmt: skip


@dataclass
class Report:
    all_adc: int | None = None
    micro_only: int | None = None
    hal_calls: dict[str, str] = field(default_factory=dict)  # library function -> the one file defining it
    defined_twice: dict[str, list[str]] = field(default_factory=dict)
    left_out: dict[str, str] = field(default_factory=dict)  # used by the list, defined only outside it
    epuck2_size: str = ""
    errors: list[str] = field(default_factory=list)


def strip_c(text: str) -> str:
    """C source without comments, string and character literals, or preprocessor lines."""
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    text = re.sub(r'"(\\.|[^"\\\n])*"', '""', text)
    text = re.sub(r"'(\\.|[^'\\\n])*'", "''", text)
    return re.sub(r"^[ \t]*#[^\n]*(\\\n[^\n]*)*", " ", text, flags=re.M)


def functions(text: str) -> tuple[set[str], set[str]]:
    """(functions and variables defined at file scope, identifiers it calls or declares extern) of a C file."""
    code = strip_c(text)
    defined: set[str] = set()
    used: set[str] = set(re.findall(r"\bextern\b[^;(]*?\b(\w+)\s*(?:\[[^\]]*\]\s*)*;", code))
    depth, start, body_from = 0, 0, None
    for i, ch in enumerate(code):
        if ch == "{":
            if depth == 0:
                head = code[start:i]
                m = re.search(r"(\w+)\s*\((?:[^()]|\([^()]*\))*\)\s*$", head)
                if m and m.group(1) not in C_KEYWORDS and "=" not in head.split("(")[0]:
                    defined.add(m.group(1))
                    body_from = i
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0 and body_from is not None:  # the end of a function body (else of an initialiser)
                used |= {c for c in re.findall(r"\b([A-Za-z_]\w*)\s*\(", code[body_from:i]) if c not in C_KEYWORDS}
                body_from = None
                start = i + 1
        elif ch == ";" and depth == 0:
            stmt = code[start:i].strip()
            if stmt and not re.match(r"(extern|typedef|static)\b", stmt) and "(" not in stmt.split("=")[0]:
                decl = re.sub(r"\{[^{}]*\}|\[[^\]]*\]", "", re.sub(r"\{[^{}]*\}", "", stmt))
                for part in decl.split(","):
                    if m := re.search(r"(\w+)\s*$", part.split("=")[0]):
                        defined.add(m.group(1))
            start = i + 1
    return defined, used


def check_link_list(hal: Path, sources: list[Path], library: Path, report: Report) -> None:
    """The link list's definitions against what the HAL and the list itself call."""
    where: dict[str, list[str]] = {}
    called: set[str] = set()
    for src in sources:
        if not src.is_file():
            report.errors.append(f"{src}: in the link list, not in the library checkout")
            continue
        d, c = functions(src.read_text(errors="replace"))
        called |= c
        for name in d:
            where.setdefault(name, []).append(str(src.relative_to(library)))
    elsewhere: dict[str, str] = {}
    listed = {s.resolve() for s in sources}
    for src in sorted(library.rglob("*.c")):
        if src.resolve() not in listed:
            for name in functions(src.read_text(errors="replace"))[0]:
                elsewhere.setdefault(name, str(src.relative_to(library)))
    report.defined_twice = {n: f for n, f in sorted(where.items()) if len(f) > 1}
    for name in sorted(functions(hal.read_text())[1]):
        if name in where:
            report.hal_calls[name] = where[name][0]
        elif name in elsewhere:
            report.errors.append(f"the HAL calls {name}, defined in {elsewhere[name]}, which the link list lacks")
    hal_defs = functions(hal.read_text())[0]
    for name in sorted(called - set(where) - hal_defs - TOOLCHAIN):
        if name in elsewhere:
            report.left_out[name] = elsewhere[name]
    for name, files in report.defined_twice.items():
        report.errors.append(f"{name} is defined {len(files)} times in the link list: {', '.join(files)}")
    for name, file in report.left_out.items():
        report.errors.append(f"the link list uses {name}, defined in {file}, which it lacks")


def make(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["make", "-s", "-C", str(FIRMWARE), *args], capture_output=True, text=True)


def run(epuck1: Path, epuck2: Path, gen: Path, build: Path) -> Report:
    report = Report()
    library = epuck1 / "library"
    hal = FIRMWARE / "hal/epuck1/hal_epuck1.c"
    flags = [
        "-mmcu=atmega2560",
        f"-I{gen}",
        f"-I{FIRMWARE}",
        f"-I{FIRMWARE}/hal/epuck1/syntax",
        "-isystem",
        str(library),
    ]
    macros = subprocess.run(["avr-gcc", *flags, "-E", "-dM", str(hal)], capture_output=True, text=True)
    if macros.returncode:
        report.errors.append(f"the e-puck1 HAL does not preprocess against {library}:\n{macros.stderr}")
    values = dict(re.findall(r"^#define (ALL_ADC|MICRO_ONLY) (\d+)", macros.stdout, flags=re.M))
    report.all_adc = int(values["ALL_ADC"]) if "ALL_ADC" in values else None
    report.micro_only = int(values["MICRO_ONLY"]) if "MICRO_ONLY" in values else None
    if "e_init_ad_scan(ALL_ADC)" not in hal.read_text() or report.all_adc is None:
        report.errors.append("the e-puck1 HAL must start the ADC scan with the library's ALL_ADC")
    elif report.all_adc == report.micro_only:
        report.errors.append(f"ALL_ADC = MICRO_ONLY = {report.all_adc}: the HAL would read the microphones only")
    srcs = make("print-epuck1-src", f"EPUCK1_LIB={epuck1}").stdout.split()
    check_link_list(hal, [Path(s) for s in srcs], library, report)
    common = [f"GEN={gen}", f"BUILD={build}", f"EPUCK1_LIB={epuck1}", f"EPUCK2_LIB={epuck2}"]
    built = make("check-hal", *common)
    if built.returncode:
        report.errors.append(f"make check-hal failed:\n{built.stdout[-3000:]}{built.stderr[-3000:]}")
    m = re.search(r"^\s*text\s+data\s+bss.*\n.*hevo\.elf$", built.stdout, flags=re.M)
    report.epuck2_size = m.group(0).strip() if m else ""
    if not built.returncode and not m:
        report.errors.append("the e-puck2 build printed no size line for hevo.elf")
    return report


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--epuck1", type=Path, required=True, help="checkout of GCtronic's e-puck library")
    ap.add_argument("--epuck2", type=Path, required=True, help="checkout of e-puck2_main-processor, submodules in")
    ap.add_argument("--gen", type=Path, help="an existing `hevo export` folder (default: export the hybrid T-maze)")
    ap.add_argument("--json", action="store_true", help="print the report as one JSON object")
    a = ap.parse_args(argv)
    if not (a.epuck1 / "library/motor_led/e_epuck_ports.h").is_file():
        ap.error(f"--epuck1 {a.epuck1}: expected a checkout of GCtronic's e-puck library (library/motor_led/...)")
    if not (a.epuck2 / "ChibiOS/os").is_dir() or not (a.epuck2 / "src/msgbus").is_dir():
        ap.error(f"--epuck2 {a.epuck2}: expected the e-puck2 library with its submodules (ChibiOS/, src/msgbus/)")
    with tempfile.TemporaryDirectory(prefix="hevo-fw-") as tmp:
        gen = a.gen
        if gen is None:
            gen = Path(tmp) / "gen"
            cmd = [sys.executable, "-m", "hevo.cli", "export", "--target", "epuck",
                   str(ROOT / "examples/tmaze-hybrid/tree.yaml"), "--out", str(gen)]  # fmt: skip
            subprocess.run(cmd, check=True, capture_output=True)
        report = run(a.epuck1.resolve(), a.epuck2.resolve(), gen.resolve(), Path(tmp) / "build")
    if a.json:
        print(json.dumps(asdict(report), indent=1))
    else:
        print(f"e-puck1: ALL_ADC = {report.all_adc}, MICRO_ONLY = {report.micro_only} (real headers)")
        print("e-puck1: library functions the HAL calls, each defined once in the link list:")
        for name, file in report.hal_calls.items():
            print(f"  {name:28s} {file}")
        print(f"e-puck2: {report.epuck2_size or 'not built'}")
        for e in report.errors:
            print(f"error: {e}")
        print("ok" if not report.errors else f"{len(report.errors)} problems")
    return 1 if report.errors else 0


if __name__ == "__main__":
    sys.exit(main())
