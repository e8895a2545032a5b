"""Read undulate's MCAP recordings: each topic as NumPy arrays, a pandas DataFrame or an
xarray Dataset, and the recorded case as a dict.

    import undulate
    rec = undulate.open("recordings/wagner.mcap")
    rec.case["time"]["dt"], rec.topics
    rec.arrays("/loads")["cl"]          # NumPy, one value per recorded step
    rec.dataframe("/loads")             # pandas, scalars per step
    rec.long("/loads", ["dp"])          # pandas, arrays in long format (step, t, index, dp)
    rec.dataset("/loads").dp            # xarray, time by station (t, sc)
"""

from .recording import Recording, open

__all__ = ["Recording", "open"]
