"""Build tools: run the notebooks, stage the book, check the site, the reproduction report."""

__all__: list[str] = []
