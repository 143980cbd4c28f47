"""The simulator's physical and sensor-model settings, and their places in the vector the kernel reads."""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields

import numpy as np

from hevo.sim.world import IR_RANGE, MAX_SPEED


@dataclass(frozen=True)
class SimParams:
    """Physical and sensor-model settings; the defaults are the paper's (docs/simulator.md)."""

    wheel_noise: float = 0.05  # sd of the multiplicative wheel-speed noise
    max_speed: float = MAX_SPEED  # m/s
    ir_noise: bool = True  # N(0,1) * floor(std) on each ray's raw value
    ir_opening_deg: float = 70.0
    ir_range: float = IR_RANGE
    ir_min_cos: float = float(np.cos(np.radians(45.0)))  # incidence cut-off
    light_range: float = 0.3  # m: reading = 1 - d / range inside the cone
    light_cone_deg: float = 22.5  # half-angle
    light_threshold: float = 0.1
    light_band: float = 0.1  # a light flashes while |y_robot - y_light| < band
    light_latch: int = 15  # steps a detected flash keeps its sensor at 1
    light_ir_boost: float = 0.35  # a sensed light raises a lateral IR: r + (1 - r) * boost
    light_ir_crossed: bool = True  # JBotEvolver raises the *opposite* side's IR
    near_range: float = 0.15  # m
    end_on_collision: bool = True
    jbot_compat: bool = True  # CTRNN output-accumulation quirk (hevo.controller.ctrnn)
    teammate_lag: int = 0  # once found, the teammate follows the robot's trail this many steps behind (0: stays)
    # two rooms (paper §7)
    dust_range: float = 0.3  # m from the body edge
    dust_cone_deg: float = 22.5  # half-angle of each of the 8 dust sensors
    button_range: float = 1.0
    button_cone_deg: float = 45.0  # half-angle of each of the 2 button sensors
    clean_reach: float = 0.05  # a spot this close to the body edge is cleaned
    # JBotEvolver's PreyPickerActuator: an activation does nothing at all with this chance (its NOISESTDEV, 0.05),
    # and stops the robot whether or not it cleans (`clean_stops`); hevo 0.1: always works, stops on a miss only
    clean_fail: float = 0.0
    clean_stops: bool = False
    dust_period: int = 100  # cycles between dust spots (10 s)
    dust_max: int = 5  # spots present at most
    door_open: int = 400  # cycles the doors stay open after a button press (40 s)
    room_lag: int = 0  # cycles the dust and button readings lag behind (JBotEvolver's `lagbuffer`)
    room_noise: float = 0.0  # sd of the noise added to a dust or button reading (JBotEvolver's LightTypeSensor: 0.01)
    room_gain_noise: float = 0.0  # sd of the noise it is then multiplied by, 1 + N(0, sd) (ConeTypeSensor: 0.05)
    # JBotEvolver's e-puck sensors (EpuckIRSensor, EpuckLightSensor; docs/simulator.md): IR zero from 12 cm,
    # noise from the upper bracket's integer std; the light sensor from the sampled light table at the body
    # edge, each light sensed once, the IR boost a step later and unclamped.  False: hevo 0.1's model.
    jbot_sensors: bool = False

    def to_array(self) -> np.ndarray:
        return np.array([float(v) for v in astuple(self)], dtype=np.float64)


_FIELDS = [f.name for f in fields(SimParams)]  # the kernel's parameter vector, in the dataclass's order
P_WHEEL_NOISE = _FIELDS.index("wheel_noise")
P_MAX_SPEED = _FIELDS.index("max_speed")
P_IR_NOISE = _FIELDS.index("ir_noise")
P_IR_OPENING = _FIELDS.index("ir_opening_deg")
P_IR_RANGE = _FIELDS.index("ir_range")
P_IR_MIN_COS = _FIELDS.index("ir_min_cos")
P_LIGHT_RANGE = _FIELDS.index("light_range")
P_LIGHT_CONE = _FIELDS.index("light_cone_deg")
P_LIGHT_THRESHOLD = _FIELDS.index("light_threshold")
P_LIGHT_BAND = _FIELDS.index("light_band")
P_LIGHT_LATCH = _FIELDS.index("light_latch")
P_LIGHT_BOOST = _FIELDS.index("light_ir_boost")
P_LIGHT_CROSSED = _FIELDS.index("light_ir_crossed")
P_NEAR_RANGE = _FIELDS.index("near_range")
P_END_ON_COLLISION = _FIELDS.index("end_on_collision")
P_JBOT = _FIELDS.index("jbot_compat")
P_TEAMMATE_LAG = _FIELDS.index("teammate_lag")
P_DUST_RANGE = _FIELDS.index("dust_range")
P_DUST_CONE = _FIELDS.index("dust_cone_deg")
P_BUTTON_RANGE = _FIELDS.index("button_range")
P_BUTTON_CONE = _FIELDS.index("button_cone_deg")
P_CLEAN_REACH = _FIELDS.index("clean_reach")
P_CLEAN_FAIL = _FIELDS.index("clean_fail")
P_CLEAN_STOPS = _FIELDS.index("clean_stops")
P_DUST_PERIOD = _FIELDS.index("dust_period")
P_DUST_MAX = _FIELDS.index("dust_max")
P_DOOR_OPEN = _FIELDS.index("door_open")
P_ROOM_LAG = _FIELDS.index("room_lag")
P_ROOM_NOISE = _FIELDS.index("room_noise")
P_ROOM_GAIN_NOISE = _FIELDS.index("room_gain_noise")
P_JBOT_SENSORS = _FIELDS.index("jbot_sensors")
