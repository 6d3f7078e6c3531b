"""The flutter boundary over Mach (`aeroarma boundary`): per Mach number one
identification, then the flutter density at the tested velocity and the flutter velocity at the
tested density from the surrogate scaled in velocity (aeroelastic/velocity.py)."""
