"""What the skills work with, and are not skills themselves.

| module | what it does |
|---|---|
| ``readouts`` | the readouts a skill is given (``paper``, ``local``, ``stereo``), chosen from a scenario's ``method`` |
| ``local_fits`` | the local fits behind the interpolating readouts |
| ``trial`` | one reach trial (place, look, reach, score) and the success criterion |
| ``perception`` | the eyes as the skills use them: the ball's centroid, the disparity |
| ``workspace`` | where targets lie (table, free), reachable and centrable poses, pose pools |
| ``reachability`` | what the body, with its locks, can reach at all (the probe's ceiling) |
| ``health`` | proprioception's record of which joints obey their commands |
| ``options`` | the names a scenario or command line may choose from (cheap to import) |
"""
