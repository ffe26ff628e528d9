# integration tests are added with the DDS layer
