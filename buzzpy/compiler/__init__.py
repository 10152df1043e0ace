"""The Buzz compiler: source -> Lark tree -> AST -> Assembly (-> bytecode)."""
