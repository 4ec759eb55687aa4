"""The classical skills: a semantic map, frontier exploration, shortest paths, heuristic controllers."""
