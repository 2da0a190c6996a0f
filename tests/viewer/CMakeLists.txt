# tests for viewer
