"""Moved to ``vilabot_warp.text.embedding`` (the env and the planner both use it); kept as an alias."""

from vilabot_warp.text.embedding import EMBEDDING_DIM, category_embedding, embed_texts, load_sentence_model  # noqa: F401
