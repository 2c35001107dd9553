//! Point location in a triangulated 2D chart (UV or the cylindrical chart of Eq. 17).
