"""`earshot eval`'s tables read back, for the report scripts: one parser of its text, so a
change to the format is made here only."""

# (first words of the section's title, numbers per row)
SECTIONS = [("Known number", 6), ("Unknown number", 6), ("Frames without a source", 2)]


def cell(text):
    """A number of a row; None where its group had no frame (`-`)."""
    return None if text == "-" else float(text)


def parse(text, methods):
    """(known, unknown, quiet) for the rows of `methods`: per method, the known-count numbers
    (MAE, ACC overall, N = 1, N = 2), the unknown-count ones (AP, best F1, its precision,
    recall, threshold, predictions) and the share of source-free frames with a detection (at
    the threshold xi, at the best-F1 threshold). A method without a row is absent."""
    tables = ({}, {}, {})
    table, width = None, 0
    for line in text.splitlines():
        starts = [i for i, (title, _) in enumerate(SECTIONS) if line.startswith(title)]
        if starts:
            table, width = tables[starts[0]], SECTIONS[starts[0]][1]
        elif line.startswith("Tracks ("):
            table = None  # rows of the same methods, other columns
        elif table is not None:
            parts = line.split()
            if parts and parts[0] in methods and len(parts) >= width + 1:
                table[parts[0]] = [cell(v) for v in parts[1:width + 1]]
    return tables
