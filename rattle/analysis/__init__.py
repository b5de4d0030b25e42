"""Analysis: what a solution means: rattle indices, impacts, modes, sweeps, sensitivity, convergence,
and the explorer (frequency response of the baseline + exact rattle SDOF + index in one call).
"""
