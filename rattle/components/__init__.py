"""Components: the physics laws and signals the models are built from (no model, no solver).

``excitation`` (engine torque), ``clutch`` (multi-stage clutch damper), ``mesh`` (Cai tooth-pair mesh
stiffness), ``contact`` (backlash contact law, eq 2.11) and ``drives`` (prescribed driving-gear
accelerations: the drive protocol of the rattle solvers).
"""
