namespace hrcsim::sim {}
