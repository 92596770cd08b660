"""Test data of the similarity report: independent solutions, copies, the rates."""
