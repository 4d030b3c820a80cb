"""Built-in machine profiles (TOML files shipped as package data)."""
