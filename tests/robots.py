"""Robots several tests take."""

import quadbound as qb

# Scout II in the sagittal-plane model (../shared/data/scoutII_model_parameters.csv)
SCOUT_II = qb.Robot(
    mass=20.865,
    inertia=1.3,
    leg_stiffness=3520,
    half_hip_separation=0.276,
    leg_length=0.323,
    gravity=9.8,
)
