import pytest


@pytest.fixture(scope="session")
def dask_client():
    """One LocalCluster of 2 worker processes for the atlas tests (the kill test's victim is
    restarted by its nanny)."""
    pytest.importorskip("distributed")
    from distributed import Client

    from freeswing.atlas.run import local_cluster

    cluster = local_cluster(2)
    client = Client(cluster)
    yield client
    client.close()
    cluster.close()
