"""Ascension Flock of Birds: decode bytes, read captures, talk to a live Flock or the emulator.

A thin layer over the project's ``fob-driver`` crate. Positions are millimetres in the
transmitter frame; ``rotation`` is the sensor's orientation ``R_s`` (sensor to transmitter,
``R_s = Rz(azimuth) Ry(elevation) Rx(roll)``). Port and device problems raise ``FlockError``
(an ``OSError``), timeouts ``TimeoutError``, bad arguments and data that ends inside a record
``ValueError``.

>>> from dualeuler import fob
>>> with fob.Emulator(birds=3, noise="none") as emulator:
...     with fob.Flock(emulator.path, birds=3) as flock:
...         by_bird = flock.stream(6)
>>> sorted(by_bird), by_bird[2].rotation.shape
([1, 2, 3], (2, 3, 3))
"""

from dualeuler._core import Emulator, Flock, FlockError, Records
from dualeuler._core import fob_decode as decode
from dualeuler._core import fob_read_capture as read_capture

__all__ = ["Emulator", "Flock", "FlockError", "Records", "decode", "read_capture"]
