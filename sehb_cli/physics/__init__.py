"""Physics of the SEHB as pure functions on SI floats (numpy only; no I/O, no units).

References used throughout:

[PTMC07] Liermann, Stammen, Murrenhoff, "Pressure tracking control for a self-energizing
    hydraulic brake", PTMC'07, Bath, 2007. Equation numbers are the paper's.
[NOTES] ``shared/papers/NOTES.md`` of this project's sources: checks of the paper's numbers,
    misprints and reconstructions (section numbers given as NOTES 1 ... NOTES 5).
[ISO3320] ISO 3320, Fluid power systems and components - Cylinder bores and piston rod
    diameters - Metric series.
"""
