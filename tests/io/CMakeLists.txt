# tests for omnimapper::io
