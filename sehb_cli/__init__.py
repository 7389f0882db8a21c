"""sehb: design, sizing and analysis of the Self-Energising Electro-Hydraulic Brake (SEHB).

Source: [PTMC07] M. Liermann, C. Stammen, H. Murrenhoff, "Pressure tracking control for a
self-energizing hydraulic brake", Symposium on Power Transmission & Motion Control, Bath, 2007.
"""

__version__ = "0.1.0"
