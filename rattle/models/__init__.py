"""Models: equations of motion built from a transmission description; they define, never integrate.

``baseline`` (laden torsional model per speed: rigid or flexible + modal reduction), ``pair`` (the
rattle SDOF of one unladen pair, eq 2.10) and ``full`` (the coupled model with every unladen pair).
"""
