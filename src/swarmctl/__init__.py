"""swarmctl: an asyncio ground station for Crazyflie swarms under motion capture.

Importing the package has no side effects: no device is touched and nothing is registered.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
