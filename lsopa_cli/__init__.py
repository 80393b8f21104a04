"""lsopa: transition motion between two motion-capture clips (GPDM + LSOPA, Li et al. 2019)."""

__version__ = "0.1.0"
