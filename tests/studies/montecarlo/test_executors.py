"""Tests of studies.montecarlo.executors: every executor returns the serial results, in task order."""

import pytest

from hinfdesign.errors import InvalidArgumentError
from studies.montecarlo.executors import DaskExecutor, ProcessExecutor, SerialExecutor, dask_available, make_executor


def _square(x):
    return x * x


TASKS = list(range(7))
EXPECTED = [x * x for x in TASKS]


def test_serial_and_progress():
    seen = []
    assert SerialExecutor().map(_square, TASKS, progress=seen.append) == EXPECTED
    assert sum(seen) == len(TASKS)


def test_process_pool_keeps_order():
    assert ProcessExecutor(workers=2).map(_square, TASKS) == EXPECTED


@pytest.mark.skipif(not dask_available(), reason="the optional extra 'dask' is not installed")
def test_dask_local_cluster_on_loopback():
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        assert DaskExecutor(scheduler=cluster.scheduler_address).map(_square, TASKS) == EXPECTED
        with Client(cluster) as client:  # the cluster is still usable: the executor closed only its client
            assert client.submit(_square, 3).result() == 9


def test_bad_choices():
    with pytest.raises(InvalidArgumentError, match="executor"):
        make_executor("mpi")
    with pytest.raises(InvalidArgumentError, match="scheduler"):
        make_executor("process", scheduler="tcp://127.0.0.1:8786")
