"""The kernel's outputs by name: per-stroke summaries and time-series channels.

The integrator writes a (strokes, len(SUMMARIES)) array and a (len(CHANNELS), samples,
strokes) one; every reader and writer goes through the index records `SUMMARY` and
`CHANNEL` (`out[SUMMARY.distance]`), which follow the order of the names, so that the
order is free (tests/test_layout.py reorders it).
"""

from typing import NamedTuple

# Per-stroke summaries: name -> (unit, meaning). The public list (frog_env.model re-exports it).
SUMMARY_FIELDS = {
    "peak_velocity": (
        "m/s",
        "largest velocity in the stroke, located between samples: the COM's, or a point on the "
        "body's (readings.velocity_reference)",
    ),
    "peak_velocity_time": ("s", "time of peak_velocity"),
    "glide_velocity": ("m/s", "velocity (as peak_velocity's) at the end of the stroke"),
    "end_velocity": (
        "m/s",
        "the COM's velocity at the end of the stroke: the whole frog's as it glides, the next "
        "stroke's v0 (glide_velocity under readings.velocity_reference: com)",
    ),
    "deceleration_pct": ("%", "100 (peak - glide) / peak; 0 when peak_velocity <= 0"),
    "distance": ("m", "the COM's displacement over the stroke"),
    "peak_thrust": ("N", "largest total thrust of both feet"),
    "peak_thrust_time": ("s", "time of peak_thrust"),
    "peak_thrust_time_frac": ("1", "peak_thrust_time / stroke duration"),
    "peak_negative_thrust": ("N", "magnitude of the most negative thrust (0 if never negative)"),
    "peak_negative_thrust_time": ("s", "time of the most negative (least) thrust"),
    "peak_negative_thrust_time_frac": ("1", "peak_negative_thrust_time / stroke duration"),
    "peak_drag_thrust": ("N", "largest drag thrust (Eq. 1, both feet)"),
    "peak_added_mass_thrust": ("N", "largest added-mass thrust (Eq. 2)"),
    "peak_negative_drag_thrust": (
        "N",
        "magnitude of the most negative drag thrust (0 if never negative)",
    ),
    "peak_negative_added_mass_thrust": (
        "N",
        "magnitude of the most negative added-mass thrust (0 if never negative)",
    ),
    "impulse_total": ("N s", "time integral of the total thrust"),
    "impulse_translational": ("N s", "of the translational thrust (drag + added mass)"),
    "impulse_rotational": ("N s", "of the rotational thrust (drag + added mass)"),
    "impulse_drag": ("N s", "of the drag thrust"),
    "impulse_added_mass": ("N s", "of the added-mass thrust"),
    "impulse_drag_translational": ("N s", "of the translational drag thrust"),
    "impulse_drag_rotational": ("N s", "of the rotational drag thrust"),
    "impulse_added_mass_translational": ("N s", "of the translational added-mass thrust"),
    "impulse_added_mass_rotational": ("N s", "of the rotational added-mass thrust"),
    "impulse_body_drag": ("N s", "of the body drag D (negative while moving forward)"),
    "impulse_first_half": ("N s", "of the total thrust over the first half of the stroke"),
    "impulse_second_half": ("N s", "of the total thrust over the second half of the stroke"),
    # Work (docs/model.md §5), both legs; only with simulate(..., work=True).
    "com_work": (
        "J",
        "distance x the mean over the stroke of |F_net| (readings.work: "
        "absolute) or of F_net (net); F_net = thrust + body drag",
    ),
    "joint_work": (
        "J",
        "work of hip, knee and ankle of both legs: sum of int |M omega| dt "
        "(readings.work: absolute) or the signed sum, joint_work_net (net)",
    ),
    "efficiency": ("1", "com_work / joint_work; 0 when joint_work <= 0 (no foot motion)"),
    "joint_work_hip": ("J", "absolute work at both hips, int |M omega| dt"),
    "joint_work_knee": ("J", "absolute work at both knees, int |M omega| dt"),
    "joint_work_ankle": ("J", "absolute work at both ankles, int |M omega| dt"),
    "joint_work_net_hip": ("J", "net (signed, Eq. 10) work at both hips, int M omega dt"),
    "joint_work_net_knee": ("J", "net (signed, Eq. 10) work at both knees"),
    "joint_work_net_ankle": ("J", "net (signed, Eq. 10) work at both ankles"),
    "joint_work_net": ("J", "net (signed, Eq. 10) work of all joints of both legs"),
    "joint_work_positive": ("J", "integral of the positive part of each joint's power, summed"),
    "joint_work_internal": ("J", "share of joint_work_net moving the segments' own inertia"),
    "joint_work_external": ("J", "share of joint_work_net against the water's load on the feet"),
    "joint_work_hydrodynamic": (
        "J",
        "share of joint_work_net against drag and added mass of thigh and shank",
    ),
    "peak_joint_power": (
        "W",
        "largest over the samples of the sum over joints and legs of "
        "|M omega|: the muscles' instantaneous power demand",
    ),
    "leg_extension_max": ("1", "largest hip-ankle distance over thigh + shank (< 1)"),
}
SUMMARIES = tuple(SUMMARY_FIELDS)
WORK_SUMMARIES = tuple(
    name
    for name in SUMMARIES
    if name.startswith(
        ("com_work", "joint_work", "efficiency", "peak_joint_power", "leg_extension")
    )
)

# Time-series channels the kernel writes (the model derives the sums): name -> (unit, meaning).
CHANNEL_FIELDS = {
    "velocity": ("m/s", "body velocity v"),
    "acceleration": ("m/s^2", "dv/dt"),
    "displacement": ("m", "body displacement since t = 0"),
    "thrust_drag_translational": ("N", "drag thrust of the net aft foot velocity (Eq. 1 split)"),
    "thrust_drag_rotational": ("N", "drag thrust of the foot's rotation (Eq. 1 split)"),
    "thrust_added_mass_translational": ("N", "Eq. 2's dv_n/dt term"),
    "thrust_added_mass_rotational": ("N", "Eq. 2's omega terms"),
    "body_drag": ("N", "drag on the body, D"),
    "foot_translational_velocity": ("m/s", "v_t, aft"),
    "foot_rotational_velocity": ("rad/s", "omega"),
    "foot_angle": ("rad", "theta_f from the body midline"),
    "joint_power_hip": ("W", "power at both hips (with work=True)"),
    "joint_power_knee": ("W", "power at both knees (with work=True)"),
    "joint_power_ankle": ("W", "power at both ankles (with work=True)"),
}
CHANNELS = tuple(CHANNEL_FIELDS)
WORK_CHANNELS = ("joint_power_hip", "joint_power_knee", "joint_power_ankle")

SummaryIndex = NamedTuple("SummaryIndex", [(name, int) for name in SUMMARIES])
ChannelIndex = NamedTuple("ChannelIndex", [(name, int) for name in CHANNELS])
SUMMARY = SummaryIndex(*range(len(SUMMARIES)))  # SUMMARY.distance: the distance's column
CHANNEL = ChannelIndex(*range(len(CHANNELS)))
N_SUMMARY, N_CHANNELS = len(SUMMARIES), len(CHANNELS)
