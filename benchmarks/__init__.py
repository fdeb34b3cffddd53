"""auv_mj's benchmarks: `python -m benchmarks [--quick]` or `auv-mj bench [--quick]`.

Each module's `run(quick) -> dict` measures one thing, prints a table and returns JSON-able
results; __main__ writes them to benchmarks/results/ (or --out). Results and the machine they
were measured on are recorded in docs/benchmarks.md. Nothing here asserts a time.
"""
