"""Reference data of the forward model and the script that made it (see make_forward_reference)."""
