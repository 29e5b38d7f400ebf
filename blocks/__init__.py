"""blocksim's built-in block libraries, registered through the ``blocksim.blocks`` entry points."""
