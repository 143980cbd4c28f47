"""The robot's side of the inputs, in integers: raw readings to the network inputs the simulator produced.

- IR: a calibrated proximity reading (`e_get_calibrated_prox`) through the inverted avg row of the sensor table
  (hevo.sim.tables.raw_to_input in floats): `1 - d'/12` in Q12, 0 at or below the floor, 1 above the 0 cm value.
  Per segment of the table: `v = V0 - ((HI16 - 16 raw) * SLOPE) >> 20`, with HI16 the segment's upper raw value
  in Q4 and SLOPE its Q12-per-raw-unit slope in Q16.
- Light flashes: an ambient reading (`e_get_ambient_light`, 12 bits, higher = darker) more than `threshold`
  below a running baseline (an exponential average over about 8 cycles) sets the sensor to 1 for `latch`
  cycles, as the simulator's flash detector does; a light that stays on is absorbed by the baseline.

The generated C computes the same integers (firmware/hevo_runtime.h).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hevo.controller.fixed import ONE
from hevo.sim.tables import IRTable, default_ir_table

FLASH_THRESHOLD = 50  # raw ambient units below the baseline (a calibration parameter)
FLASH_LATCH = 15  # cycles, as in the simulator
BASELINE_SHIFT = 3  # the baseline follows 1/8 of each difference


@dataclass(frozen=True)
class IRInverse:
    floor: int  # raw at or below: input 0
    top: int  # raw at or above: input 1
    hi16: list[int]  # per segment: upper raw value in Q4
    lo16: list[int]
    v0: list[int]  # input at the segment's upper raw value (its near distance), Q12
    slope: list[int]  # Q12 per raw unit, Q16


def ir_inverse(table: IRTable | None = None) -> IRInverse:
    t = table or default_ir_table()
    a, start, rise = t.avg_coef  # the float conversion's segments (hevo.sim.tables.raw_to_input), quantised
    hi16 = [round(x * 16) for x in a[:-1]]
    lo16 = [round(x * 16) for x in a[1:]]
    v0 = [round(x * ONE) for x in start[1:]]
    slope = [round(x * ONE * 65536) for x in rise[1:]]
    return IRInverse(int(np.floor(a[-1])), int(np.ceil(a[0])), hi16, lo16, v0, slope)


def ir_input(inv: IRInverse, raw: int) -> int:
    """Q12 network input of one calibrated IR reading (the first bracketing segment from 0 cm, as in floats)."""
    if raw <= inv.floor:
        return 0
    if raw >= inv.top:
        return ONE
    r16 = raw * 16
    for hi, lo, v0, s in zip(inv.hi16, inv.lo16, inv.v0, inv.slope, strict=True):
        if lo <= r16 <= hi:
            v = v0 - (((hi - r16) * s) >> 20)
            return 0 if v < 0 else (ONE if v > ONE else v)
    return 0


@dataclass
class FlashDetector:
    """One lateral sensor's flash detector; `step(ambient)` returns its Q12 input."""

    threshold: int = FLASH_THRESHOLD
    latch_steps: int = FLASH_LATCH
    baseline16: int = -1  # Q4; -1 until the first reading
    latch: int = 0

    def step(self, ambient: int) -> int:
        if self.baseline16 < 0:
            self.baseline16 = ambient * 16
        if self.latch == 0 and (self.baseline16 >> 4) - ambient > self.threshold:
            self.latch = self.latch_steps
        self.baseline16 += (ambient * 16 - self.baseline16) >> BASELINE_SHIFT
        if self.latch > 0:
            self.latch -= 1
            return ONE
        return 0
