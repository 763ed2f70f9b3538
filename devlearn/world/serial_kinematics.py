"""The serial arm's geometry and kinematics, read off its asset (serial_arm.xml).

`SerialArm` holds the shoulder's position, the two link lengths and the joint limits as the
compiled model has them (no number written twice), and maps joint angles to the hand's
position (forward) and back (inverse, the one elbow bend the limits allow), and gives the
hand's motion per joint turn (`jacobian`). The world, the
trial placement and the scripted controller put the hand where they want it through these.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

ASSET_PATH = Path(__file__).with_name("serial_arm.xml")


def load_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ASSET_PATH))


@dataclass(frozen=True)
class SerialArm:
    """The arm's sizes: shoulder (x, y), link lengths, joint limits (radians)."""

    shoulder: tuple[float, float]
    upper_arm: float
    forearm: float
    shoulder_range: tuple[float, float]
    elbow_range: tuple[float, float]

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> "SerialArm":
        shoulder = model.body("upper_arm").pos
        return cls(
            shoulder=(float(shoulder[0]), float(shoulder[1])),
            upper_arm=float(model.body("forearm").pos[0]),
            forearm=float(model.body("hand").pos[0]),
            shoulder_range=tuple(float(v) for v in model.joint("shoulder").range),
            elbow_range=tuple(float(v) for v in model.joint("elbow").range),
        )

    def forward(self, angles: np.ndarray) -> np.ndarray:
        """[..., 2] joint angles (shoulder, elbow) -> [..., 2] the hand's centre (x, y)."""
        angles = np.asarray(angles, dtype=np.float64)
        q1, q12 = angles[..., 0], angles[..., 0] + angles[..., 1]
        x = self.shoulder[0] + self.upper_arm * np.cos(q1) + self.forearm * np.cos(q12)
        y = self.shoulder[1] + self.upper_arm * np.sin(q1) + self.forearm * np.sin(q12)
        return np.stack([x, y], axis=-1)

    def jacobian(self, angles: np.ndarray) -> np.ndarray:
        """[..., 2] joint angles -> [..., 2, 2] d(hand x, y) / d(shoulder, elbow)."""
        angles = np.asarray(angles, dtype=np.float64)
        q1, q12 = angles[..., 0], angles[..., 0] + angles[..., 1]
        l1, l2 = self.upper_arm, self.forearm
        return np.stack(
            [
                np.stack([-l1 * np.sin(q1) - l2 * np.sin(q12), -l2 * np.sin(q12)], axis=-1),
                np.stack([l1 * np.cos(q1) + l2 * np.cos(q12), l2 * np.cos(q12)], axis=-1),
            ],
            axis=-2,
        )

    def at_limit(self, angles: np.ndarray, margin: float = 0.05) -> np.ndarray:
        """[..., 2] joint angles -> [...] bool: a joint within `margin` rad of (or past) one of
        its limits, where a torque pushing that way turns nothing."""
        angles = np.asarray(angles, dtype=np.float64)
        low = np.array([self.shoulder_range[0], self.elbow_range[0]])
        high = np.array([self.shoulder_range[1], self.elbow_range[1]])
        return ((angles <= low + margin) | (angles >= high - margin)).any(axis=-1)

    def inverse(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """[..., 2] hand positions -> ([..., 2] joint angles, [...] reachable): the elbow bends
        the one way its limits allow; a point out of reach, or past a joint limit, is not
        reachable (its angles are then meaningless)."""
        points = np.asarray(points, dtype=np.float64)
        dx, dy = points[..., 0] - self.shoulder[0], points[..., 1] - self.shoulder[1]
        l1, l2 = self.upper_arm, self.forearm
        cos_elbow = (dx * dx + dy * dy - l1 * l1 - l2 * l2) / (2 * l1 * l2)
        elbow = np.arccos(np.clip(cos_elbow, -1.0, 1.0))
        shoulder = np.arctan2(dy, dx) - np.arctan2(l2 * np.sin(elbow), l1 + l2 * np.cos(elbow))
        shoulder = (shoulder + np.pi) % (2 * np.pi) - np.pi
        reachable = (
            (np.abs(cos_elbow) <= 1.0)
            & (shoulder >= self.shoulder_range[0])
            & (shoulder <= self.shoulder_range[1])
            & (elbow >= self.elbow_range[0])
            & (elbow <= self.elbow_range[1])
        )
        return np.stack([shoulder, elbow], axis=-1), reachable
