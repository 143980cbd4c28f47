"""`hevo calibrate` writes a sensor table the simulator reads, from the paper's sampling protocol."""

import pytest
from click.testing import CliRunner

from hevo.cli import main
from hevo.robot.calibrate import DISTANCES_CM, calibrate
from hevo.robot.protocol import Readings
from hevo.sim.tables import load_ir_table


class ScriptedRobot:
    """Readings that fall with the distance the obstacle was last placed at (and a little noise)."""

    def __init__(self):
        self.d = 0.0
        self.n = 0

    def cycle(self, left, right):
        self.n += 1
        base = int(4000 / (1 + self.d))
        return Readings(tuple(base + (self.n % 3) + k for k in range(8)), (3950,) * 8)


def test_calibration_table_loads_in_the_simulator(tmp_path):
    robot = ScriptedRobot()
    asked = []

    def confirm(d):
        asked.append(d)
        robot.d = d

    out = tmp_path / "ir.csv"
    stats = calibrate(robot, [0, 2, 5, 7], "test-bot", out, confirm, seconds=0.3, rate=100)
    assert asked == list(DISTANCES_CM)
    assert stats.shape == (4, len(DISTANCES_CM), 2)
    t = load_ir_table(out)
    assert list(t.distances_cm) == list(DISTANCES_CM)
    assert t.ref.shape == (4, len(DISTANCES_CM)) and t.names[0] == "test-bot/0"
    assert t.avg[0] > t.avg[-1]  # readings fall with distance
    assert abs(t.ref[1, 0] - (4000 + 1 + 2)) < 1.5  # sensor 2 at 0 cm: base + mean of the 0, 1, 2 jitter + 2
    assert (t.std > 0).all()


def test_calibrate_bad_input(tmp_path):
    r = CliRunner().invoke(main, ["calibrate", "--port", "x", "--out", str(tmp_path / "t.csv"), "--sensors", "9"])
    assert r.exit_code == 2 and "--sensors 9" in r.output
    r = CliRunner().invoke(main, ["calibrate", "--port", "/dev/nonexistent", "--out", str(tmp_path / "t.csv")])
    assert r.exit_code == 2 and "cannot open" in r.output


@pytest.mark.parametrize(
    "text, pattern",
    [
        ("", r"not an IR table"),
        ("a,b,c\n", r"the header must start kind,robot,sensor"),
        ("kind,robot,sensor,d0.0,d1.0\navg,all,all,5,1\nref,r,s,5\nstd,r,s,1,1\n", r"row 3 .*expected 2 finite"),
        ("kind,robot,sensor,d0.0,d1.0\navg,all,all,5,nan\nref,r,s,5,1\nstd,r,s,1,1\n", r"row 2 .*finite values"),
        ("kind,robot,sensor,d1.0,d0.0\navg,all,all,5,1\nref,r,s,5,1\nstd,r,s,1,1\n", r"distances .* must increase"),
        ("kind,robot,sensor,d0.0,d1.0\navg,all,all,5,1\nref,r,s,5,1\n", r"matching ref/std rows"),
        ("kind,robot,sensor,d0.0,d1.0\nmean,all,all,5,1\n", r"kind 'mean', expected avg, ref or std"),
    ],
)
def test_a_bad_ir_table_is_refused_with_its_file_and_row(tmp_path, text, pattern):
    from hevo.sim.tables import TableError

    p = tmp_path / "t.csv"
    p.write_text(text)
    with pytest.raises(TableError, match=pattern) as err:
        load_ir_table(p)
    assert str(p) in str(err.value)
