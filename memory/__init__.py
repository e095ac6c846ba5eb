"""The dynamic spatio-semantic voxel memory with Redundancy-Aware Memory Pruning (DREAM, Sec. III-A)."""
