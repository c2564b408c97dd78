from tonekit.cli import main

main()
