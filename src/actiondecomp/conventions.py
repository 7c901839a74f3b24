"""Joint order, names and sign conventions shared by every part of the project.

Angles are sagittal-plane joint angles in degrees: hip and knee flexion positive,
ankle dorsiflexion positive, 0 = anatomical standing posture.
"""

JOINTS: tuple[str, ...] = ("l_hip", "r_hip", "l_knee", "r_knee", "l_ankle", "r_ankle")
"""Column order of every action matrix Y (T, 6)."""

JOINT_LABELS: dict[str, str] = {
    "l_hip": "L hip flexion",
    "r_hip": "R hip flexion",
    "l_knee": "L knee flexion",
    "r_knee": "R knee flexion",
    "l_ankle": "L ankle dorsiflexion",
    "r_ankle": "R ankle dorsiflexion",
}

JOINT_SHORT: dict[str, str] = {
    "l_hip": "L hip",
    "r_hip": "R hip",
    "l_knee": "L knee",
    "r_knee": "R knee",
    "l_ankle": "L ankle",
    "r_ankle": "R ankle",
}
"""The joints' names on a figure's axis or legend."""

POPULATIONS: tuple[str, ...] = (
    "adult_female",
    "adult_male",
    "td_child_female",
    "td_child_male",
    "dcd_child",
)

DEV_CLASSES: tuple[str, ...] = ("adult", "td_child", "dcd_child")

POPULATION_CLASS: dict[str, str] = {
    "adult_female": "adult",
    "adult_male": "adult",
    "td_child_female": "td_child",
    "td_child_male": "td_child",
    "dcd_child": "dcd_child",
}

POPULATION_SEX: dict[str, str] = {
    "adult_female": "F",
    "adult_male": "M",
    "td_child_female": "F",
    "td_child_male": "M",
    "dcd_child": "",
}
