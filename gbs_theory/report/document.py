"""The content of a report, independent of its output format.

A report is a list of :class:`Section`; each section holds blocks (paragraphs, tables,
figures). :mod:`gbs_theory.report.render` turns the same document
into a self-contained HTML page and a Markdown page, so the two always say the same.
"""

import math
import numbers
from dataclasses import dataclass, field

__all__ = ["Paragraph", "Table", "Figure", "Section", "fmt"]


@dataclass(frozen=True)
class Paragraph:
    """A paragraph of plain text (Markdown-style ``**bold**`` and ``code`` are kept as is)."""

    text: str


@dataclass(frozen=True)
class Table:
    """A table of already formatted cells.

    Attributes
    ----------
    header : tuple of str
    rows : tuple of tuple of str
        Each row has ``len(header)`` cells.
    caption : str
    """

    header: tuple
    rows: tuple
    caption: str = ""

    def __post_init__(self):
        object.__setattr__(self, "header", tuple(str(h) for h in self.header))
        object.__setattr__(self, "rows", tuple(tuple(str(c) for c in row) for row in self.rows))


@dataclass(frozen=True)
class Figure:
    """A figure written to disk as PNG and SVG, with the data files behind it.

    Attributes
    ----------
    name : str
        File stem: the images are ``figures/<name>.png`` and ``.svg``.
    caption : str
    png : bytes
        The PNG image (embedded in the HTML page as base64).
    files : tuple of str
        Every file written for the figure, relative to the report folder (images and data).
    """

    name: str
    caption: str
    png: bytes = field(repr=False)
    files: tuple = ()

    @property
    def png_path(self):
        return f"figures/{self.name}.png"


@dataclass(frozen=True)
class Section:
    """One section of a report.

    Attributes
    ----------
    key : str
        Stable identifier (the HTML anchor and the test handle), e.g. ``"problem"``.
    title : str
    blocks : tuple
        Paragraphs, tables and figures, in order.
    available : bool
        False when the section's computation was skipped on request (e.g. a verdict budget
        of 0); its text then says so.
    """

    key: str
    title: str
    blocks: tuple = ()
    available: bool = True


def fmt(value, digits=4, *, zero=0.0):
    """A number as a reader should see it: to the digits that mean something, and no more.

    Parameters
    ----------
    value : object
        A bool (``yes``/``no``), an integer (exactly), a real number, or anything else
        (``str(value)``).
    digits : int, default 4
        Significant digits of a real number; float noise beyond them is dropped, so
        ``0.09999999999999998`` prints as ``0.1`` and ``30.000000001`` as ``30``.
    zero : float, default 0
        Resolution of the value: ``|value| <= zero`` prints as ``0`` (e.g. a coherence
        ``c* = -3.98e-11`` certified within a gap of ``4.3e-9``). ``-0`` always prints as ``0``.

    Returns
    -------
    str
    """
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    try:
        x = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if abs(x) <= zero or x == 0:
        return "0"
    text = f"{x:.{digits}g}"
    rounded = float(text)
    if rounded == 0:
        return "0"
    if rounded == int(rounded) and abs(rounded) < 10 ** digits:
        return str(int(rounded))
    return text
