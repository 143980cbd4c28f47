"""The exit statuses of the `hevo` commands, in one place: scripts and CI branch on them (docs/exit-status.md)."""

from __future__ import annotations

from enum import IntEnum


class ExitCode(IntEnum):
    OK = 0
    DIFFERS = 1  # a check found the robot's code or log differing from the Python reference (replay, --verify)
    BAD_INPUT = 2  # a bad file, option or state; the message names it
    DOES_NOT_FIT = 3  # hevo export: over the robot's budget; offboard.json written instead
    LINK_LOST = 4  # hevo offboard: the serial link failed, whether or not it came back

    @staticmethod
    def signalled(signum: int) -> int:
        """A run stopped by signal `signum` (motors stopped first), as a shell reports a killed process."""
        return 128 + signum
