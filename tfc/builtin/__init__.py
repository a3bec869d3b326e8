"""Built-in data shipped with tfc: cases and calibrated FE bodies (TOML)."""
