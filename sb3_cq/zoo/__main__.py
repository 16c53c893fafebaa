"""``python -m sb3_cq.zoo train|enjoy|plot_train|plot_from_file|all_plots [zoo arguments]``."""

from sb3_cq.zoo import main

if __name__ == "__main__":
    main()
