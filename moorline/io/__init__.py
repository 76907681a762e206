"""Reading line models from files: TOML configurations (and MoorDyn input files)."""
from .config import bundled_cases, load_config, model_from_dict

__all__ = ["bundled_cases", "load_config", "model_from_dict"]
