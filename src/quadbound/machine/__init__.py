"""The designed robot in MuJoCo: its MJCF model (mjcf), the ground mapping (ground), the stride
runner (run) and ``quadbound verify`` (verify)."""
