"""The lark grammar of sdflang, shipped inside the package as ``sdflang.grammar``."""
