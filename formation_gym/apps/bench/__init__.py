"""``formation-gym bench <what>``: one module per benchmark, timed with the helpers of :mod:`.timing`."""
