from nico_life.cli import main

main()
