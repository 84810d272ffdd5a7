#!/usr/bin/python3
"""What the plot scripts share: reading the programs' CSV files."""
import csv


def read_csv(path):
    """The rows of a CSV file the programs write, as dicts by column name; the comment lines
    (starting with #) before the header are skipped."""
    with open(path, newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))
