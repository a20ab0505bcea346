"""Bags: record topics to rosbag2-style MCAP, read bags back for replay, import logged rig CSV data.

- `BagRecorder(path)`: `.add_topic(name, typename, qos)`, `.write(topic, msg_or_bytes, log_ns, publish_ns)`,
  `.flush()`, `.close()`; a context manager. (drill_twin.bag.recorder)
- `open_bag(path, require={topic: typename})` / `BagReader(path)`: topics, `messages()`, `series()`,
  `require()`, `check_times()`; InputError for unusable bags. (drill_twin.bag.reader)
- `import_csv(csv, out, {column: topic or quantity})`: CSV with units -> Float64 topics in SI.
  (drill_twin.bag.csv_import)
- `drill_twin.bag.topics`: canonical measured topics and their quantities/units.
"""
from drill_twin.bag.reader import BagMessage, BagReader, TopicInfo, open_bag
from drill_twin.bag.recorder import BagRecorder, QosProfile


def import_csv(*args, **kwargs):
    """See drill_twin.bag.csv_import.import_csv (imported on first use: it loads pint)."""
    from drill_twin.bag.csv_import import import_csv as _import_csv

    return _import_csv(*args, **kwargs)


__all__ = ["BagRecorder", "QosProfile", "BagReader", "BagMessage", "TopicInfo", "open_bag", "import_csv"]
