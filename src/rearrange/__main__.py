from rearrange.cli import run

run()
