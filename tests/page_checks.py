"""Checks of pages a person reads (the study report, the gallery), shared by the tests."""
from __future__ import annotations

import html
import re
from collections import Counter

#: A Python object's default repr, as a script that forgot a ``;`` or ``_ =`` prints it.
OBJECT_REPR = re.compile(r"<[A-Za-z_][\w.]* object at 0x[0-9a-fA-F]+>")


def object_reprs(page: str) -> list:
    """Every ``<... object at 0x...>`` in an HTML page's text."""
    return OBJECT_REPR.findall(html.unescape(page))


def repeated_sentences(page: str, most: int = 3) -> list:
    """(sentence, times) of each sentence that more than ``most`` cells of one table hold."""
    out = []
    for table in re.findall(r"<table.*?</table>", page, flags=re.S):
        cells = [html.unescape(re.sub(r"<[^>]+>", "", c)) for c in
                 re.findall(r"<td[^>]*>(.*?)</td>", table, flags=re.S)]
        counts = Counter(s.strip() for c in cells for s in re.split(r"(?<=\.)\s+", c)
                         if len(s.strip()) > 20)
        out += [(s, n) for s, n in counts.items() if n > most]
    return out
