#!/usr/bin/python3
"""What the plot scripts share: reading the programs' CSV files, their command lines."""
import csv


def read_csv(path):
    """The rows of a CSV file the programs write, as dicts by column name; the comment lines
    (starting with #) before the header are skipped."""
    with open(path, newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def directory_and_reference(args):
    """(DIR, REFERENCE or None) of the command line `DIR [--reference REFERENCE]`; None when
    the arguments are of another form."""
    if len(args) == 3 and args[1] == "--reference":
        return args[0], args[2]
    if len(args) == 1:
        return args[0], None
    return None
