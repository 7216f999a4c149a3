"""Orchestration only (no physics): worked examples, reproductions, sweeps."""
