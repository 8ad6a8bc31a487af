"""The file edge: every TOML file discsqueal reads, through one checked reader.

``toml``        :class:`TomlReader`: one error style naming the file, the key, the value and the range
``disc``        disc files <-> :class:`~discsqueal.meshes.geometry.DiscGeometry` (exact round trip)
``conditions``  ``[contact]``, ``[operation]``, ``[analysis]`` -> :class:`~discsqueal.analysis.conditions.Conditions`
``study``       study files -> :class:`~discsqueal.study.design.Study`
"""

from .conditions import parse_conditions, read_conditions
from .disc import DiscFile, dump_disc, dumps_disc, load_disc, loads_disc, parse_disc, read_disc, reads_disc
from .study import loads_study, parse_study, read_study
from .toml import TomlReader, decode, read_text

__all__ = [
    "DiscFile",
    "TomlReader",
    "decode",
    "dump_disc",
    "dumps_disc",
    "load_disc",
    "loads_disc",
    "loads_study",
    "parse_conditions",
    "parse_disc",
    "parse_study",
    "read_conditions",
    "read_disc",
    "read_study",
    "read_text",
    "reads_disc",
]
