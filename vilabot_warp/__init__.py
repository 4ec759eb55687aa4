"""vilabot-warp: the ViLaBot assistive home robot, rebuilt on USD scenes, Warp/Taichi ray casting
and rsl-rl. Nothing runs on import; see ``vilabot --help``."""

__version__ = "0.1.0"
