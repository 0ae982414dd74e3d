"""Sub-commands of ``nsmbs`` that evaluate genomes and run searches (filled in as they land)."""


def add_commands(sub):
    return sub
