"""Reproduction of the paper's Section 4: its example plant (eq. 41), the three controllers on
identical noise, metrics, figures and the claims table (`auv-mj paper`)."""
