# tests for omnimapper::backend
