"""``python -m sb3_cq.zoo SCRIPT [zoo arguments]``: the zoo's scripts with CAQ registered (``SCRIPTS``)."""

from sb3_cq.zoo import main

if __name__ == "__main__":
    main()
