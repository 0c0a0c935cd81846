"""The fault-tolerance atlas of a mission: for every state of a manoeuvre and every joint that
could fail there, where to lock it, whether its neighbour can drive it there, and whether the
tasks can still be finished; computed on Dask, written as resumable partitioned Parquet.

``freeswing.atlas(...)`` (the function, see ``freeswing.atlas.run.atlas``) returns a DataFrame.
Note that the attribute ``freeswing.atlas`` is that function; import the modules by their full
names (``from freeswing.atlas.mission import read_mission``).
"""
