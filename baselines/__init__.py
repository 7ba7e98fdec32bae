"""Baseline planners: DRL-VO and classical reference planners."""
