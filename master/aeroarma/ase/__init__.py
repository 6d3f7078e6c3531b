"""Aeroservoelasticity: LQG design on G_sa, margins (design), the closed-loop procedure, controller.fmu."""
