"""The application: episodes and sequences, player mode, the train / evaluate / compare drivers,
figures, video and episode files, and the ``nlswarm`` command line. It may import every layer.
"""
