# tests for meshing
