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


TRACK_FIGURES = ("MOTA", "MOTP", "IDF1", "IDP", "IDR")  # then the counts
TRACK_COUNTS = ("IDSW", "FM", "tracks", "false", "missed", "speakers")
MEDIAN_SWITCHES = "median identity switches per speaker and clip:"


def parse_tracks(text, methods):
    """The Tracks table (`earshot eval --tracks`) for the rows of `methods`: per method a
    dict of its CLEAR-MOT and IDF1 figures (floats), its counts (ints; "missed" and
    "speakers" from its "M of S" column) and "median", its median identity switches per
    speaker and clip (the line under the table lists one per row, in row order). A method
    without a row is absent; a table whose median line is missing or does not match its
    rows is refused (ValueError), so every row returned has its median."""
    rows, order, in_table, medians_read = {}, [], False, False
    for line in text.splitlines():
        if line.startswith("Tracks ("):
            in_table = True
            continue
        if not in_table:
            continue
        if MEDIAN_SWITCHES in line:
            medians = line.split(MEDIAN_SWITCHES, 1)[1].split()
            if len(medians) != len(order):
                raise ValueError(f"earshot eval: {len(medians)} median identity switches "
                                 f"for {len(order)} rows of tracks")
            for name, median in zip(order, medians):
                if name in rows:
                    rows[name]["median"] = float(median)
            medians_read = True
            break
        parts = line.split()
        if len(parts) == 13 and parts[11] == "of":
            order.append(parts[0])
            if parts[0] in methods:
                row = dict(zip(TRACK_FIGURES, map(float, parts[1:6])))
                row.update(zip(TRACK_COUNTS, map(int, parts[6:11] + parts[12:13])))
                rows[parts[0]] = row
    if order and not medians_read:
        raise ValueError(f"earshot eval: {len(order)} rows of tracks but no line of median "
                         f"identity switches under them")
    return rows
