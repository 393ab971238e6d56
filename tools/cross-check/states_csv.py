"""The columns `names` of every row of a state CSV `sans run` wrote, as text, in that order
(the comparers' one reader of the suite's output)."""
import csv

def columns(path, names):
    with open(path, newline='') as f:
        reader = csv.reader(f)
        header = next(reader, [])
        index = [header.index(c) for c in names] if header else []
        return [[r[i] for i in index] for r in reader]
