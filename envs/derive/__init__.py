"""Scripts that derive the shipped data files of ``envs`` from sources outside the repo."""
