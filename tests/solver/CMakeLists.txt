# tests for solver
