"""Text embeddings (the packaged MiniLM model), shared by the env's goal observation, the skills
and the planner; below all of them in the import graph."""
