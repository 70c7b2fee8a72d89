"""Which topics ``nao bag record`` subscribes to.

Named topics are recorded whatever they are. With ``-a`` every topic is, except hidden ones
(a name component starting with ``_``, e.g. ``/_action/status``, unless
``--include-hidden-topics``) and :data:`NOISE_TOPICS` (``/rosout``, ``/parameter_events``,
which every node, the recorder included, publishes; name them to record them). ``-e REGEX``
adds topics whose name contains a match; ``-x REGEX`` removes such ones from ``-a``/``-e``.
Both search the name, as rosbag2's ``TopicFilter`` does (``std::regex_search``): ``-e tf``
selects ``/tf`` and ``/tf_static``; anchor with ``^...$`` for a whole name.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field

NOISE_TOPICS = ("/rosout", "/parameter_events")


def is_hidden(name: str) -> bool:
    return any(part.startswith("_") for part in name.split("/") if part)


@dataclass
class TopicSelection:
    topics: frozenset[str] = field(default_factory=frozenset)
    all_topics: bool = False
    regex: re.Pattern[str] | None = None
    exclude: re.Pattern[str] | None = None
    include_hidden: bool = False

    @classmethod
    def create(cls, topics: Iterable[str] = (), *, all_topics: bool = False,
               regex: str | None = None, exclude_regex: str | None = None,
               include_hidden: bool = False) -> TopicSelection:
        """Build a selection; topic names are made absolute. Raises ``re.error``."""
        names = frozenset(t if t.startswith("/") else f"/{t}" for t in topics)
        return cls(names, all_topics, re.compile(regex) if regex else None,
                   re.compile(exclude_regex) if exclude_regex else None, include_hidden)

    @property
    def is_empty(self) -> bool:
        return not (self.topics or self.all_topics or self.regex)

    def selects(self, name: str) -> bool:
        if name in self.topics:
            return True
        if not (self.all_topics or (self.regex and self.regex.search(name))):
            return False
        if self.exclude and self.exclude.search(name):
            return False
        if name in NOISE_TOPICS:
            return False
        return self.include_hidden or not is_hidden(name)
