"""The PLC side: the Structured Text regulator, its tags, the soft-PLC and the Python reference."""
