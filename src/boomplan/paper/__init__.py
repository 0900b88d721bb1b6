"""Reproducing Liu et al. (2023): its cases, published figures, experiments, claims and report.

Nothing here is needed to plan; :func:`boomplan.paper.experiments.reproduce` runs it all.
"""
