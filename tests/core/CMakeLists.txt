# tests for omnimapper::core
