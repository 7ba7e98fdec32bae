"""Gymnasium envs, their registration and the top-down renderer."""
