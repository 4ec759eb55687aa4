"""Moved to ``vilabot_warp.text.embedding`` (the env and the planner both use it); kept as an alias."""

from vilabot_warp.text.embedding import (  # noqa: F401
    EMBEDDING_DIM,
    category_embedding,
    embed_cached,
    embed_texts,
    load_sentence_model,
    torch_threads,
)
