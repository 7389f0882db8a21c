"""The nonlinear brake model: parameters from a spec, a vectorised right-hand side."""
