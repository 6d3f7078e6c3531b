"""FMI: stepping FMUs through fmpy (cosim), building them (build), the native libraries (native)."""
